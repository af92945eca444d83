//! The ROS 2 side: message types with their exact wire layout. (The node, which translates
//! messages to library calls and back, builds on these.)

pub mod config;
pub mod display;
pub mod files;
pub mod grower;
pub mod jobs;
pub mod joints;
pub mod learn;
pub mod motion_plan;
pub mod moveit_msgs;
pub mod msgs;
pub mod node;
pub mod objects;
pub mod param_services;
pub mod params;
pub mod pose_goal;
pub mod regions;
pub mod repair;
pub mod replan;
pub mod reply_wait;
pub mod request;
pub mod response;
pub mod scene_msgs;
pub mod state;
pub mod viz_msgs;
pub mod watch;
pub mod world;
