tcpcal_layer(sim DEPS tcpcal_calib tcpcal_rig tcpcal_robot tcpcal_camera tcpcal_tool LIBS opencv_core opencv_imgproc
  TEST_DEPS opencv_calib3d)
