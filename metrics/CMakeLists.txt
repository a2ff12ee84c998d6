# What is not a metric but every layer needs (Expected/Status, images, files, progress).
add_subdirectory(base)
# Pure functions over poses, depth maps and tables: the base layer, std and Eigen only.
rio10_library(metrics DEPS rio10_base Eigen3::Eigen TEST_DEPS ${OpenCV_LIBS})
