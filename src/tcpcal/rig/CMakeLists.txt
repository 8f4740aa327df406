# Stereo-rig calibration from board images: OpenCV's chessboard and circle-grid detectors
# (calib3d, features2d) and a Ceres refinement of both cameras and right_from_left.
tcpcal_layer(rig DEPS tcpcal_vision LIBS Ceres::ceres opencv_calib3d opencv_features2d
  TEST_DEPS tcpcal_sim)
