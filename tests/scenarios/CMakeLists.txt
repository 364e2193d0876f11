# The top floor's tests, one folder per room (scenarios/<room> ↔ tests/scenarios/<room>).
foreach(room config tasks world server view study cluster cli)
  add_subdirectory(${room})
endforeach()
