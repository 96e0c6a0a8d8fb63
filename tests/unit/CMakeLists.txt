# Unit tests: small programs against the library (pure helpers, tested alone
# in milliseconds). Each prints what it checked to standard output (the
# harness compares it with the .output file) and exits non-zero on a failed
# check, so a broken helper fails even if its printout happened to match.
set(TEST_LIBRARIES meshtie_lib)
deal_ii_pickup_tests()

# The house: no include points from a room to a later one (doc/architecture.md).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME unit/include_graph
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/include_graph.py)
endif()

# A run owns only the files it wrote: manifest, a user's files kept, a killed
# run's predecessor summary intact, the input in the folder refused.
if(Python3_Interpreter_FOUND)
  add_test(NAME unit/output_folder
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check_output_folder.py
            $<TARGET_FILE:meshtie>)
  set_tests_properties(unit/output_folder PROPERTIES TIMEOUT 600)
endif()

# Command-line overrides (--set): the answer of the edited file, listed in the
# summary and its hash, refusals once on 2 ranks.
if(Python3_Interpreter_FOUND)
  add_test(NAME unit/command_line
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check_command_line.py
            $<TARGET_FILE:meshtie>)
  set_tests_properties(unit/command_line PROPERTIES TIMEOUT 600)
endif()

# The error estimate after a direct solve: the scene at p + 1 by the two-level
# CG (the factorization at p as its coarse level), estimates equal AMG-CG's.
if(Python3_Interpreter_FOUND)
  add_test(NAME unit/two_level_estimate
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check_two_level_estimate.py
            $<TARGET_FILE:meshtie>)
  set_tests_properties(unit/two_level_estimate PROPERTIES TIMEOUT 600)
endif()

# CalculiX/Abaqus decks: 'meshtie deck.inp' from another folder, the kept
# translation rerun, 2 ranks, --validate/--dry-run, a raised order, broken decks.
if(Python3_Interpreter_FOUND)
  add_test(NAME unit/abaqus_deck
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check_deck.py
            $<TARGET_FILE:meshtie>)
  set_tests_properties(unit/abaqus_deck PROPERTIES TIMEOUT 600)
endif()

# The SLURM batch script run with bash in a fake SLURM environment: the
# memory the job was granted named by the run, a job granted too little
# refused once, a typo refused by --validate before any launch.
if(Python3_Interpreter_FOUND)
  add_test(NAME unit/batch_job
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check_batch_job.py
            $<TARGET_FILE:meshtie>)
  set_tests_properties(unit/batch_job PROPERTIES TIMEOUT 600)
endif()
