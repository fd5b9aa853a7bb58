//! Simulated driver: Degonda Twist t4 wheelchair, two SICK TiM561 lidars, walls and pedestrians.
