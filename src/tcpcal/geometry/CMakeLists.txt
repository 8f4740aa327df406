tcpcal_layer(geometry DEPS tcpcal_util LIBS Eigen3::Eigen)
