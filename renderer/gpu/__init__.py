"""GL objects owned by the render thread: the context, programs, buffers, textures, shader sources."""
