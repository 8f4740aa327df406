# SQLite for the calibration history (history.h; Debian's libsqlite3-dev). calib3d only in
# tests: the dataset writer's observations are cross-checked with cv::projectPoints.
find_package(SQLite3 REQUIRED)
tcpcal_layer(dataset DEPS tcpcal_controller tcpcal_calib tcpcal_sim tcpcal_vision tcpcal_robot
  LIBS nlohmann_json::nlohmann_json SQLite::SQLite3 TEST_DEPS opencv_calib3d)
