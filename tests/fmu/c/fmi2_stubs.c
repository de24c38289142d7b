/* FMI 2.0 functions the test FMUs do not support: exported so that importers
 * which resolve every symbol up front load the library, and answering
 * fmi2Error (3). Deliberately compiled without fmi2Functions.h: the
 * arguments are never read. */
#define STUB(name) int name() { return 3; }
STUB(fmi2SerializedFMUstateSize)
STUB(fmi2SerializeFMUstate)
STUB(fmi2DeSerializeFMUstate)
STUB(fmi2GetDirectionalDerivative)
STUB(fmi2EnterEventMode)
STUB(fmi2NewDiscreteStates)
STUB(fmi2EnterContinuousTimeMode)
STUB(fmi2CompletedIntegratorStep)
STUB(fmi2SetTime)
STUB(fmi2SetContinuousStates)
STUB(fmi2GetDerivatives)
STUB(fmi2GetEventIndicators)
STUB(fmi2GetContinuousStates)
STUB(fmi2GetNominalsOfContinuousStates)
STUB(fmi2SetRealInputDerivatives)
STUB(fmi2GetRealOutputDerivatives)
STUB(fmi2GetStatus)
STUB(fmi2GetRealStatus)
STUB(fmi2GetIntegerStatus)
STUB(fmi2GetBooleanStatus)
STUB(fmi2GetStringStatus)
