tcpcal_layer(calib DEPS tcpcal_camera tcpcal_sim LIBS Ceres::ceres opencv_calib3d opencv_features2d opencv_imgcodecs TEST_DEPS tcpcal_sim)
