# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# stb (libstb-dev) writes the PNGs: the tool's dependency only, never the library's.
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_executable(surfgrasp_cli main.cpp commands.cpp classify_commands.cpp train_command.cpp fit_command.cpp scene_command.cpp scene_picture.cpp demo_scene.cpp demo_command.cpp image.cpp)
set_target_properties(surfgrasp_cli PROPERTIES OUTPUT_NAME surfgrasp)
target_link_libraries(surfgrasp_cli PRIVATE surfgrasp::sim CLI11::CLI11 nlohmann_json::nlohmann_json
                                            PkgConfig::STB)
target_compile_options(surfgrasp_cli PRIVATE -Wall -Wextra)
