"""The replay: the 100 Hz tick loop joining network, predictor, controller and robot side."""
