# What robot controllers read and write: vendor pose numbers and text, tool data, robot programs
# and the robot link's line formats.
tcpcal_layer(controller DEPS tcpcal_robot tcpcal_geometry TEST_DEPS tcpcal_sim)
