# Issue 13's plant scenario, short (docs/estimator.md, "Online offset tracking: the plant
# scenarios"): 25 s of offsets_hanging, `wbe sim` -> `wbe replay --track-offsets` (no DDS),
# checked against the plant's truth by scripts/offsets_figures.py --check. Tolerances: a factor
# 3-4 above what the 180 s run measured (max force error 0.07 N after 60 s, moment 0.003 N m;
# a push moved an offset by 0.066 N; the offsets' part of tau_e 0.013 N m), well inside the
# goals (1 N, 0.1 N m; 0.2 N; 0.1 N m), so a real regression fails and noise does not.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME offsets.hanging_short
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/offsets_figures.py
          --wbe $<TARGET_FILE:wbe> --source ${PROJECT_SOURCE_DIR}
          --scenario offsets_hanging --duration 25
          --contacts root_link,l_hand,r_hand,l_lower_leg,r_lower_leg
          --converged-after 10 --work ${CMAKE_CURRENT_BINARY_DIR}/hanging_short --check
          --max-force-error 0.25 --max-moment-error 0.015 --max-push-move 0.15
          --max-push-tau-e 0.04 --max-false-tau-e 0.04
          --expect-observable l_arm_ft,r_arm_ft,l_leg_ft,r_leg_ft --min-pushes 1)
set_tests_properties(offsets.hanging_short PROPERTIES TIMEOUT 300 LABELS offsets)
