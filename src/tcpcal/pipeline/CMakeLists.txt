# calibrate, recalibrate and check as library calls returning result structs.
tcpcal_layer(pipeline DEPS tcpcal_dataset tcpcal_plan tcpcal_controller TEST_DEPS tcpcal_sim)
