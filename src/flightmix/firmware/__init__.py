"""What the ROSflight firmware does: canned tables, the firmware mixer, the controller.

It stands on the parameters (:mod:`flightmix.params`: the schema and ``ParamSet``) and the
model (:mod:`flightmix.model`).
"""
