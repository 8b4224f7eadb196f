"""The model of the vehicle: airframe value, motor and rotor model, constants, effectiveness.

Pure values and maths on numpy arrays. It imports nothing of flightmix but
:mod:`flightmix.errors` and the parameter schema (:mod:`flightmix.params.schema`): no files,
no CLI, no plots.
"""
