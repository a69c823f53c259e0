"""Drake LeafSystems of the paper's block diagram (figure 5) and the plain numpy mathematics they use."""
