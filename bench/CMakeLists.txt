# Benchmark programs; bench/run NAME (bench/NAME.sh) is the entry point. Each lives in
# bench/NAME/ and builds into build/bench/NAME/.
add_subdirectory(fitting)
add_subdirectory(e2e)
add_subdirectory(profile)
add_subdirectory(landmarks)
add_subdirectory(render)
add_subdirectory(texturing)
