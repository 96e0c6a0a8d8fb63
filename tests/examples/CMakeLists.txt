# Every documented example in prm/ must pass 'meshtie --validate', run from the
# repository root as the README says (mesh files are relative to it).
file(GLOB _examples ${CMAKE_SOURCE_DIR}/prm/*.prm)
foreach(_prm ${_examples})
  get_filename_component(_name ${_prm} NAME)
  string(REGEX REPLACE "\\.prm$" "" _name ${_name})
  add_test(NAME examples/validate_${_name} COMMAND meshtie --validate ${_prm}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(examples/validate_${_name} PROPERTIES
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endforeach()
