# imgproc for thresholds and contours, imgcodecs for the CLI's image reading. TEST_DEPS tcpcal_sim
# joins once the renderer (sim) exists: sim sits above vision, so only the tests may link it.
tcpcal_layer(vision DEPS tcpcal_camera LIBS opencv_core opencv_imgproc opencv_imgcodecs)
