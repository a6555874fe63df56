"""Controllers behind one interface (controller): passive, the LQR family (lqr, sea_estimate), the clairvoyant
bound (clairvoyant), preview, the probe MPC (mpc), the classical designs per plant (classical) and learned
policies (policy)."""
