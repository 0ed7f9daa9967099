# navcal_synthetic: synthetic LED frames with known centroids, for `navcal bench detect` and the
# tests. Not test code: no GoogleTest, nothing asserted.
add_library(navcal_synthetic STATIC)
target_sources(navcal_synthetic PRIVATE bench_frames.cpp synthetic_led.cpp)
navcal_include_root(navcal_synthetic tools/synthetic)
target_link_libraries(navcal_synthetic PUBLIC navcal_core)
navcal_set_warnings(navcal_synthetic)
