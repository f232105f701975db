wriggle_add_fmu(
  NAME RigidBody
  CLASS wriggle::RigidBody
  HEADER rigid_body.hpp
  README README.md
  SOURCES rigid_body.cpp variables.cpp)
