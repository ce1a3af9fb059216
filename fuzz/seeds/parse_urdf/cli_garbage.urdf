This is not a URDF file.
Just some text, with <unbalanced> tags & stray ampersands.
