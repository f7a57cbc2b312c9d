ferro_library(ferro_mpc)
target_link_libraries(ferro_mpc PUBLIC ferro_model PkgConfig::IPOPT)
