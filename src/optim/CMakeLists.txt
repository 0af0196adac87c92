# The search engines of chapter 3. Eigen (and NLopt for the simplex) only.
vitruvian_module(optim
  SOURCES
    types.cpp random.cpp parallel.cpp batch.cpp kernels.cpp mean_shift.cpp
    resampling.cpp estimates.cpp point_blocks.cpp propagation.cpp particle_filter.cpp
    kernel_particle_filter.cpp genome.cpp genetic_algorithm.cpp nelder_mead.cpp
  DEPS vitruvian::core Eigen3::Eigen ${VITRUVIAN_NLOPT} Threads::Threads
  TESTS
    random_test.cpp parallel_test.cpp kernels_test.cpp mean_shift_test.cpp
    resampling_test.cpp particle_filter_test.cpp kernel_particle_filter_test.cpp point_blocks_test.cpp
    genetic_algorithm_test.cpp nelder_mead_test.cpp
  BENCHMARKS
    optim_benchmark.cpp
)
