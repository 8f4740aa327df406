tcpcal_layer(plan DEPS tcpcal_calib tcpcal_sim)
