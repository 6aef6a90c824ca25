# The outcome of a simulation_interfaces call. Services add their own codes from 101 up.
uint8 FEATURE_UNSUPPORTED = 0
uint8 OK = 1
uint8 NOT_FOUND = 2
uint8 INCORRECT_STATE = 3
uint8 OPERATION_FAILED = 4

uint8 result
string error_message
