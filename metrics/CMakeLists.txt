# Pure functions over poses, depth maps and tables: std and Eigen only.
rio10_folder(metrics DEPS Eigen3::Eigen)
