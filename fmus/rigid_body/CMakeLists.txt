wriggle_add_fmu(
  NAME RigidBody
  README README.md
  SOURCES rigid_body.cpp variables.cpp)
