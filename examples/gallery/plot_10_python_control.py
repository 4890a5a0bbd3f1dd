"""
Linearisation with python-control
=================================

:func:`auvsmc.interfaces.pycontrol.plant_system` is the plant as a python-control
``nlsys`` (states v, r, ψ, x_n, y; inputs δ_s, δ_b), built on auvsmc's own plant function, so
python-control's linearisation, analysis and interconnection apply. We linearise about
straight-line motion, check the Jacobian against auvsmc's closed form
(:func:`~auvsmc.interfaces.pycontrol.plant_jacobian`), and look at the sway–yaw poles and the
frequency response from the bow rudder to the yaw rate.
"""

import control
import matplotlib.pyplot as plt
import numpy as np

from auvsmc.interfaces import plant_jacobian, plant_system

plant = plant_system()
lin = control.linearize(plant, np.zeros(5), np.zeros(2))  # straight-line motion, psi = 0
A, B = plant_jacobian(psi=0.0)
print("Jacobian matches the closed form:", np.allclose(lin.A, A, atol=1e-5))
print("A =\n", np.round(lin.A, 4))
print("sway-yaw poles:", np.round(np.linalg.eigvals(lin.A[:2, :2]), 4))

# %%
# From the bow rudder δ_b (input 1) to the yaw rate r (state 1):
yaw = control.ss(lin.A[:2, :2], lin.B[:2, 1:2], [[0.0, 1.0]], [[0.0]])
omega = np.logspace(-2, 2, 200)
response = control.frequency_response(yaw, omega)
fig, ax = plt.subplots(2, 1, figsize=(7, 5), sharex=True, layout="constrained")
ax[0].loglog(omega, np.abs(response.complex.ravel()))
ax[0].set_ylabel("|r / δ_b|")
ax[1].semilogx(omega, np.degrees(np.unwrap(np.angle(response.complex.ravel()))))
ax[1].set_ylabel("phase (deg)")
ax[1].set_xlabel("angular frequency (rad per normalized time)")
plt.show()
