# Tests of firmware/model: the A1 parameters and the leg kinematics.
locopush_add_test(NAME test_a1_params SOURCES test_a1_params.cpp LIBS locopush_model LABELS unit)
locopush_add_test(NAME test_leg_kinematics SOURCES test_leg_kinematics.cpp LIBS locopush_model LABELS unit)
locopush_add_test(NAME test_angles SOURCES test_angles.cpp LIBS locopush_model LABELS unit)
