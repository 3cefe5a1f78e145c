gsashape_add_module(NAME dynamics PUBLIC_DEPS Eigen3::Eigen)
