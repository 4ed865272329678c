// placeholder, replaced by the simulated plant
