// The tests' dense reference model (tests/cpp/dense_reference.cpp), compiled into the
// benchmark binary too, so that bench_model.cpp times fast and dense in the same run.
#include "../tests/cpp/dense_reference.cpp"
