"""Wrong: returns the kit's own rotations instead of writing them."""
rot_y = kin.rot_y
rot_z = kin.rot_z
