"""What the coordinates are used for: interpolation, decal UVs and seamless layouts."""
