# The top floor's tests, one folder per room (scenarios/<room> ↔ tests/scenarios/<room>).
foreach(room config tasks world server cli)
  add_subdirectory(${room})
endforeach()
