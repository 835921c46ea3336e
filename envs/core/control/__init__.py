"""Control laws and estimators the envs and baselines share: slip ratio control, friction compensation, the
driving force observer and friction estimation, filters."""
