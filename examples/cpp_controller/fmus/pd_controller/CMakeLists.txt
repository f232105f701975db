wriggle_add_fmu(NAME PDControllerCpp README README.md SOURCES variables.cpp)
