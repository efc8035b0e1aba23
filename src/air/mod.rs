//! Stage `bl-airmesh`: the air mesh, simplices between the outer front of the layers and the far
//! field, whose positivity keeps the layers from running into each other (paper §2 item 3, §4.2.4).

pub mod air_mesh_2d;
