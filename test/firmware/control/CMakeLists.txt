locopush_add_test(NAME test_gait SOURCES test_gait.cpp LIBS locopush_control)
locopush_add_test(NAME test_swing_leg SOURCES test_swing_leg.cpp LIBS locopush_control locopush_hal)
locopush_add_test(NAME test_path SOURCES test_path.cpp LIBS locopush_control)
locopush_add_test(NAME test_contact_optimizer SOURCES test_contact_optimizer.cpp LIBS locopush_control)
