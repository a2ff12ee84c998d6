# The baselines: image retrieval and PnP (the only users of OpenCV features2d and calib3d).
rio10_library(baselines DEPS rio10_dataset rio10_formats rio10_metrics TBB::tbb opencv_core
              opencv_imgproc opencv_features2d opencv_calib3d TEST_DEPS rio10_synth rio10_scoring)
