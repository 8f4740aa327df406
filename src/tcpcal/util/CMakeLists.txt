# Eigen for the Gaussian statistics (header-only).
tcpcal_layer(util LIBS Eigen3::Eigen)
