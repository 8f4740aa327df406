tcpcal_add_layer(util
  SOURCES check.cc status.cc input_error.cc atomic_file.cc)

tcpcal_add_test(util_test
  SOURCES status_test.cc atomic_file_test.cc
  DEPS tcpcal_util)
