"""mink's weighted QP behind the solver interface, on a MuJoCo model of the robot."""
