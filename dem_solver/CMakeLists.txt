# dem_solver: library and executable
