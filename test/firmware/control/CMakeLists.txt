locopush_add_test(NAME test_gait SOURCES test_gait.cpp LIBS locopush_control)
