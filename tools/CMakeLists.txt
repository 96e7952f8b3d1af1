# Offline tools run by hand; their outputs are committed.
add_subdirectory(shape_model)
