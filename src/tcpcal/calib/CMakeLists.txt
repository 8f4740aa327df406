# The TCP and tool-frame solvers. The synthetic scenes of their tests live in sim, which only
# the test binary links.
tcpcal_layer(calib DEPS tcpcal_camera tcpcal_tool LIBS Ceres::ceres TEST_DEPS tcpcal_sim)
