# text/: the number formatter shared by every library (dem/ included): no dependencies.
add_library(talus_text number_text.cpp)
target_include_directories(talus_text PUBLIC ${PROJECT_SOURCE_DIR})
talus_warnings(talus_text)
