/* FMI 2.0 functions the Model Exchange test FMUs do not support (the
 * Co-Simulation ones among them): exported so that importers which resolve
 * every symbol up front load the library, and answering fmi2Error (3).
 * Deliberately compiled without fmi2Functions.h: the arguments are never read. */
#define STUB(name) int name() { return 3; }
STUB(fmi2SerializedFMUstateSize)
STUB(fmi2SerializeFMUstate)
STUB(fmi2DeSerializeFMUstate)
STUB(fmi2GetDirectionalDerivative)
STUB(fmi2SetRealInputDerivatives)
STUB(fmi2GetRealOutputDerivatives)
STUB(fmi2DoStep)
STUB(fmi2CancelStep)
STUB(fmi2GetStatus)
STUB(fmi2GetRealStatus)
STUB(fmi2GetIntegerStatus)
STUB(fmi2GetBooleanStatus)
STUB(fmi2GetStringStatus)
