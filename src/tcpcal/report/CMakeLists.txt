tcpcal_layer(report DEPS tcpcal_pipeline tcpcal_controller LIBS nlohmann_json::nlohmann_json)
