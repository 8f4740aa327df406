tcpcal_add_layer(geometry
  SOURCES so3.cc rigid3.cc
  DEPS tcpcal_util
  LIBS Eigen3::Eigen)

tcpcal_add_test(geometry_test
  SOURCES so3_test.cc rigid3_test.cc
  DEPS tcpcal_geometry)
