# Each scenario's SUMO network, built from its .nod.xml and .edg.xml by netconvert into
# ${CMAKE_BINARY_DIR}/scenarios/NAME/NAME.net.xml (coordinates kept as written).
set(VELOPOSE_SCENARIO_NETS "")
foreach(name crossroads)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${name})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${name}/${name}.net.xml)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E env SUMO_HOME=/usr/share/sumo ${Sumo_NETCONVERT}
            --node-files ${src}/${name}.nod.xml --edge-files ${src}/${name}.edg.xml
            --offset.disable-normalization true --no-turnarounds true --xml-validation never
            --output-file ${out} --no-warnings true
    DEPENDS ${src}/${name}.nod.xml ${src}/${name}.edg.xml
    COMMENT "netconvert ${name}")
  list(APPEND VELOPOSE_SCENARIO_NETS ${out})
endforeach()
add_custom_target(scenario_nets ALL DEPENDS ${VELOPOSE_SCENARIO_NETS})
