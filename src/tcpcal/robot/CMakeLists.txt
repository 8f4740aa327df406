tcpcal_layer(robot DEPS tcpcal_geometry)
