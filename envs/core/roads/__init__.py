"""Roads: surfaces and friction maps (`surfaces`), height profiles and LiDAR preview (`profiles`), road sensing
from the scans (`sensing`) and tracks of straights and arcs (`track`)."""
