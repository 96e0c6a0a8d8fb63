# Each input here must be rejected; the reference output holds the message.
set(TEST_TARGET meshtie_expect_failure)
deal_ii_pickup_tests()
# Open MPI refuses to run as root (CI, containers) without these; one BLAS thread per rank.
get_property(_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${_tests} PROPERTIES ENVIRONMENT
  "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
# a hang in the gmsh library's child process (issue #28) fails in 2 minutes
set_tests_properties(bad_input/gmsh_library_crash_mpi.release PROPERTIES TIMEOUT 120)
