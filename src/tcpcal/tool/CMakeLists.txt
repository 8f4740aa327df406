# The domain nouns of the tool: its targets and the kinds of calibration pose.
tcpcal_layer(tool DEPS tcpcal_geometry TEST_DEPS tcpcal_sim)
