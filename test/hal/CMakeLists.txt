locopush_add_test(NAME test_hal_commands SOURCES test_commands.cpp LIBS locopush_hal)
