vitruvian_module(core TESTS core_test.cpp)
