# imgproc for thresholds and contours. Image files through libspng (PNG) and libturbojpeg (JPEG),
# Debian's libspng-dev and libturbojpeg0-dev, not OpenCV's imgcodecs (image_file.h says why).
# The renderer (sim) is the detector's test bench: sim sits above vision, so only the tests link
# it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMAGE_CODECS REQUIRED IMPORTED_TARGET spng libturbojpeg)
tcpcal_layer(vision DEPS tcpcal_camera tcpcal_tool LIBS opencv_core opencv_imgproc
  PkgConfig::IMAGE_CODECS TEST_DEPS tcpcal_sim)
