"""Ant Colony Optimisation and exact solvers on a movement-point grid."""
