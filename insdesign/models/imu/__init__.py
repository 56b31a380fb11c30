"""The inertial measurement unit: the sensors' specification (:mod:`.spec`), their error
model and the increments it corrupts (:mod:`.errors`), and the Allan variance of the
specification (:mod:`.allan`)."""
