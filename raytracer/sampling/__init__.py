"""Sample positions on the film and their reconstruction into pixels."""
