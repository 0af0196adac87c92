# The search engines of chapter 3. Eigen (and NLopt for the simplex) only.
vitruvian_module(optim
  SOURCES
    types.cpp random.cpp parallel.cpp batch.cpp kernels.cpp mean_shift.cpp
    resampling.cpp estimates.cpp point_blocks.cpp pair_sums.cpp mixture_density.cpp propagation.cpp particle_filter.cpp
    kernel_particle_filter.cpp genome.cpp genetic_algorithm.cpp nelder_mead.cpp
  DEPS vitruvian::core Eigen3::Eigen ${VITRUVIAN_NLOPT} Threads::Threads
  TESTS
    types_test.cpp random_test.cpp parallel_test.cpp kernels_test.cpp mean_shift_test.cpp
    resampling_test.cpp pair_sums_test.cpp particle_filter_test.cpp kernel_particle_filter_test.cpp point_blocks_test.cpp
    genetic_algorithm_test.cpp nelder_mead_test.cpp mixture_density_test.cpp
  BENCHMARKS
    optim_benchmark.cpp
)

# The pair sums' AVX2 build may fuse multiply-adds (FMA3 comes with AVX2 on
# every processor that has it): 25 % faster; the builds then agree to rounding.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(pair_sums.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast")
endif()
