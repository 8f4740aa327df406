# imgproc for thresholds and contours, imgcodecs for reading images. The renderer (sim) is the
# detector's test bench: sim sits above vision, so only the tests link it.
tcpcal_layer(vision DEPS tcpcal_camera tcpcal_tool LIBS opencv_core opencv_imgproc opencv_imgcodecs
  TEST_DEPS tcpcal_sim)
