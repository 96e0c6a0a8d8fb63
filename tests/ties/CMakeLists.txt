set(TEST_TARGET meshtie)
deal_ii_pickup_tests()
# Open MPI refuses to run as root (CI, containers) without these; one BLAS thread per rank.
get_property(_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${_tests} PROPERTIES ENVIRONMENT
  "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
