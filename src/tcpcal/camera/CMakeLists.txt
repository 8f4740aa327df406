# OpenCV core for FileStorage (rig YAML); calib3d only in tests, as the cross-check.
tcpcal_layer(camera DEPS tcpcal_geometry LIBS opencv_core TEST_DEPS opencv_calib3d)
