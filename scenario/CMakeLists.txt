# Scenario files: the Scenario struct, TOML reading, validation and writing, key access.
include(${PROJECT_SOURCE_DIR}/cmake/SlvsLibrary.cmake)
slvs_library(scenario)
target_link_libraries(slvs_scenario PUBLIC slvs_model PRIVATE tomlplusplus::tomlplusplus)
include(${PROJECT_SOURCE_DIR}/cmake/SlvsEmbedText.cmake)
slvs_embed_text(slvs_scenario ${PROJECT_SOURCE_DIR}/scenarios/default.toml "slvs::inline scenario::default_scenario_toml")
