tcpcal_layer(util)
