# The plant poke suite of issue 12 (docs/localisation.md, "The poke suite"), short: 20 pokes on
# ten arm and leg links (fixed base) and 10 on the torso and arms (standing), plus the quiet
# scenarios; scripts/localisation_suite.py --quick --check asserts the goals the long run meets
# (its QUICK_CHECKS). The long run is the same script without --quick.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME localisation.poke_suite
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/localisation_suite.py --quick
          --check --wbe $<TARGET_FILE:wbe> --out ${CMAKE_CURRENT_BINARY_DIR}/poke_suite)
set_tests_properties(localisation.poke_suite PROPERTIES TIMEOUT 300)
