this is not < a URDF file
