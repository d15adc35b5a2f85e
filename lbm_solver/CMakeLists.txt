# lbm_solver: library and executable
