# A key that is a sequence: yaml-cpp cannot convert it to a name.
? [name, urdf]
: robot
