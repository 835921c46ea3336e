"""SB3 glue: the VecEnv adapter, model building and loading, the evaluation loop, the scoreboard."""
