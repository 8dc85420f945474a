// Explicit instantiation of the dynamics algorithms for double.
#include "hzd/dynamics.hxx"

HZD_INSTANTIATE_DYNAMICS(double)
