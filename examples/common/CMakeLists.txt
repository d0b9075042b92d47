# The embedded default vocal tract (procedural tongue, muscles, palate, pharynx, jaw, hyoid, lips and
# airway) shared by the example programs: target glossa_vocal_tract (alias glossa::vocal_tract).
file(GLOB glossa_vocal_tract_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
file(GLOB glossa_vocal_tract_headers CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/include/glossa/vocal_tract/*.hpp")
add_library(glossa_vocal_tract STATIC ${glossa_vocal_tract_sources} ${glossa_vocal_tract_headers})
add_library(glossa::vocal_tract ALIAS glossa_vocal_tract)
target_compile_features(glossa_vocal_tract PUBLIC cxx_std_17)
target_include_directories(glossa_vocal_tract PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(glossa_vocal_tract PUBLIC glossa::fem glossa::muscle glossa::airway glossa::contact)
glossa_set_warnings(glossa_vocal_tract)
